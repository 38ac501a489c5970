coddyac_runtime_library(coddyac_streaming
  SOURCES clip_timing.cpp streamer.cpp
  DEPS Threads::Threads)
