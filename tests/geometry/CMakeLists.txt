# Geometry codec tests (label codec: they also run under ASan + UBSan with CODDYAC_CODEC_ONLY).
# The tests reach into the encoder's internals (PCA, quantizer) to check their properties.
coddyac_add_test(geometry_codec_test SOURCES geometry_codec_test.cpp vertex_prediction_test.cpp row_fit_test.cpp
  column_products_test.cpp coefficient_smoothing_test.cpp
  DEPS coddyac_geometry_encoder LABELS codec)
target_include_directories(geometry_codec_test PRIVATE ${PROJECT_SOURCE_DIR}/cooker/src)
coddyac_add_test(geometry_hostile_input_test SOURCES geometry_hostile_input_test.cpp
  DEPS coddyac_geometry_encoder LABELS codec)
coddyac_add_test(geometry_rate_control_test SOURCES geometry_rate_control_test.cpp
  DEPS coddyac_geometry_encoder LABELS codec)
coddyac_add_test(geometry_edgebreaker_test SOURCES geometry_edgebreaker_test.cpp
  DEPS coddyac_geometry_encoder coddyac_connectivity_encoder coddyac_connectivity_decoder LABELS codec)
