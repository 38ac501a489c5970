coddyac_cooker_library(coddyac_geometry_encoder
  SOURCES trajectory_pca.cpp segment_quantizer.cpp geometry_encoder.cpp rate_control.cpp
  DEPS coddyac_geometry_decoder Eigen3::Eigen Threads::Threads)
