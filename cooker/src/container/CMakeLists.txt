# Writing .cmp files: no tinygltf or encoder dependency, so it builds with CODDYAC_CODEC_ONLY.
coddyac_cooker_library(coddyac_container_writer
  SOURCES container_writer.cpp atomic_file.cpp
  DEPS coddyac_asset coddyac_entropy)
