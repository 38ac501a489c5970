coddyac_runtime_library(coddyac_geometry_decoder
  SOURCES vertex_prediction.cpp coefficient_smoothing.cpp temporal_coding.cpp geometry_decoder.cpp segment_reconstruct.cpp
  DEPS coddyac_entropy)
# GCC pairs the two probability estimates of each binary model into one SSE register at every
# update (moves between general and vector registers around two scalar adds): ~8 extra
# instructions per decision in the hot loops, 2 % of the decoding time.
set_source_files_properties(temporal_coding.cpp geometry_decoder.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-fno-tree-slp-vectorize>")
# The row fit (row_fit.h) must give the encoder's numbers bit for bit: no fused multiply-adds.
target_compile_options(coddyac_geometry_decoder PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-ffp-contract=off>)
