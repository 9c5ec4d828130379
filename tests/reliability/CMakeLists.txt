# The reliability label: hostile and careless input against real files and real
# processes (devices, FIFOs, huge and sparse files, kill -9 during saves). Each suite's
# name says the library part it covers, so unit filters by part pick these up too.
mn_add_test(reliability_test reliability
  SOURCES file_io_limits_test.cpp model_limits_test.cpp save_fault_test.cpp save_kill_test.cpp
          pixel_format_strides_test.cpp test_files.cpp
  LIBS marionette_model marionette_core PkgConfig::PNG)
