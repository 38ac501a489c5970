coddyac_runtime_library(coddyac_geometry_decoder
  SOURCES vertex_prediction.cpp temporal_coding.cpp geometry_decoder.cpp segment_reconstruct.cpp
  DEPS coddyac_entropy)
