target_sources(palletdock_core PRIVATE status.cc capped_text.cc)
