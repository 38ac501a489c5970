# Reliability of the runtime decoders on damaged and hostile .cmp files (label codec: built with
# -DCODDYAC_CODEC_ONLY=ON and run under ASan + UBSan). The asset is built in the test from the
# encoders and the container writer; tests/fuzz provides the checksum fixer and the meshes.
coddyac_add_test(codec_reliability_test
  SOURCES corruption_test.cpp hostile_counts_test.cpp allocation_counter.cpp
  DEPS coddyac_asset coddyac_container_writer coddyac_connectivity_encoder coddyac_geometry_encoder
  LABELS codec)
