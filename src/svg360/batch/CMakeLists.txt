find_package(OpenSSL REQUIRED)
svg360_library(batch
  SOURCES items.cc ledger.cc child.cc batch.cc report.cc
  DEPS svg360_util OpenSSL::Crypto
  TESTS batch_test.cc)
