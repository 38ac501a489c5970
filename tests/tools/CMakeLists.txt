# End-to-end tests of the command-line tools, run as processes (paths from generator expressions).
if(TARGET coddyac-cook AND TARGET coddyac-decode)
  coddyac_add_test(tools_test
    SOURCES tools_test.cpp
    DEPS coddyac_cook
    LABELS tools
    TIMEOUT 900)
  target_compile_definitions(tools_test PRIVATE
    CODDYAC_COOK_TOOL="$<TARGET_FILE:coddyac-cook>"
    CODDYAC_DECODE_TOOL="$<TARGET_FILE:coddyac-decode>"
    CODDYAC_INFO_TOOL="$<TARGET_FILE:coddyac-info>"
    CODDYAC_MAKE_SAMPLE_TOOL="$<TARGET_FILE:coddyac-make-sample>")
  add_dependencies(tools_test coddyac-cook coddyac-decode coddyac-info coddyac-make-sample)
endif()
