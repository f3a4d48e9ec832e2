find_package(OpenSSL REQUIRED)
svg360_library(eval
  SOURCES roundtrip.cc metrics.cc novel_views.cc report.cc bench3d.cc ablation.cc bench_run.cc bench_splat.cc fidelity.cc corpus.cc
  DEPS svg360_pipeline OpenSSL::Crypto
  TESTS metrics_test.cc novel_views_test.cc corpus_test.cc)
