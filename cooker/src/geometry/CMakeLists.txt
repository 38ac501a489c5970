coddyac_cooker_library(coddyac_geometry_encoder
  SOURCES column_products.cpp trajectory_pca.cpp segment_quantizer.cpp geometry_encoder.cpp rate_control.cpp
  DEPS coddyac_geometry_decoder Eigen3::Eigen Threads::Threads)
# The row fit (runtime/src/geometry/row_fit.h) must give the decoder's numbers bit for bit.
target_compile_options(coddyac_geometry_encoder PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off>)
