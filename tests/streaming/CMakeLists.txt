coddyac_add_test(streaming_test
  SOURCES streaming_test.cpp clip_timing_test.cpp asset_concurrency_test.cpp
  DEPS coddyac_streaming coddyac_asset
  LABELS streaming)
