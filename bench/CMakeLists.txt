# benchmarks are added per stage
