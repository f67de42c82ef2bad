coverbal_add_test(NAME host_util_test SOURCES job_runner_test.cpp LIBS coverbal_host_util
                  LABELS unit)
