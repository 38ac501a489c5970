coddyac_add_test(entropy_test SOURCES range_coder_test.cpp DEPS coddyac_entropy LABELS codec)
