coddyac_add_test(gpu_test
  SOURCES gpu_test.cpp
  DEPS coddyac::vulkan
  LABELS gpu)
