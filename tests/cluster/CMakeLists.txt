# Many daemons behind HAProxy (docker/haproxy/mpm-front.cfg): three mpmd and the balancer as
# real processes on loopback, through the Python client (pytest). Skips without haproxy.
if(TARGET mpmd AND TARGET mpmctl AND TARGET mpm_client_stubs)
  add_test(NAME cluster_haproxy
           COMMAND ${MPM_PYTHON} -m pytest -q -rs -p no:cacheprovider tests/cluster
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(cluster_haproxy PROPERTIES
    TIMEOUT 400
    SKIP_REGULAR_EXPRESSION "haproxy is not installed"
    LABELS cluster
    ENVIRONMENT "MPMD=$<TARGET_FILE:mpmd>;MPMCTL=$<TARGET_FILE:mpmctl>;MPM_CLIENT_STUBS=${PROJECT_BINARY_DIR}/client/python/mpm_client_stubs;PYTHONPATH=${PROJECT_SOURCE_DIR}/client/python;PYTHONDONTWRITEBYTECODE=1;OMP_WAIT_POLICY=passive")
endif()
