# The coordinator, workers and `mural job` as real processes on loopback.
mural_cc_test(NAME cluster_test SRCS cluster_test.cc DEPS mural::coordinator mural::proto_grpc
  LABELS system concurrency)
target_compile_definitions(cluster_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(cluster_test mural mural-coordinator mural-worker)
# The daemons' flags: help, ranges and usage errors, as real processes.
mural_cc_test(NAME daemon_flags_test SRCS daemon_flags_test.cc DEPS absl::strings
  LABELS system concurrency)
target_compile_definitions(daemon_flags_test PRIVATE
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(daemon_flags_test mural-coordinator mural-worker)
# Many nodes on one machine: a coordinator node and three worker nodes in network namespaces
# on a bridge, TLS on a real address, node kills, an nftables cut and a coordinator restart
# in one job; netns_slow_link_test the same with node w3 behind a delaying TCP forwarder
# (delay_forwarder.py, 50 ms each way). They need root (CAP_NET_ADMIN) and nft; without,
# exit 77 (skipped, with the reason).
set(netns_test_command /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.py
  $<TARGET_FILE:mural> $<TARGET_FILE:mural-coordinator> $<TARGET_FILE:mural-worker>)
add_test(NAME netns_test COMMAND ${netns_test_command} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME netns_slow_link_test COMMAND ${netns_test_command} --slow-link-ms 50
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(netns_test netns_slow_link_test PROPERTIES LABELS "netns;system"
  SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
# The daemons' logs: --log-level on real processes, the ready lines at every level.
mural_cc_test(NAME daemon_log_test SRCS daemon_log_test.cc DEPS absl::strings
  LABELS system concurrency)
target_compile_definitions(daemon_log_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(daemon_log_test mural mural-coordinator mural-worker)
# The daemons' /metrics scraped by a real Prometheus (Debian's prometheus, started by the
# test on loopback): after a job, the accepted-trials counter equals the job's trials and
# promtool accepts both endpoints; the coordinator's HTTPS and loopback rule. Without
# prometheus, promtool or openssl: exit 77 (skipped, with the reason).
add_test(NAME prometheus_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/prometheus_test.py
    $<TARGET_FILE:mural> $<TARGET_FILE:mural-coordinator> $<TARGET_FILE:mural-worker>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(prometheus_test PROPERTIES LABELS "prometheus;system"
  SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)
# The dashboard in a real headless Chromium (Debian's chromium and chromium-driver, driven by
# python3-selenium): log in (a wrong token gets the login page), progress advancing, the end
# with report.json's success rates, merged.mpl downloaded through the page byte for byte
# `mural job download`'s, a viewer that cannot cancel. Screenshots into the build tree
# (docs/images/ holds the ones the docs show). Without them: exit 77 (skipped, the reason).
add_test(NAME dashboard_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py
    $<TARGET_FILE:mural> $<TARGET_FILE:mural-coordinator> $<TARGET_FILE:mural-worker>
    --screenshots ${CMAKE_BINARY_DIR}/dashboard-screenshots
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(dashboard_test PROPERTIES LABELS "browser;system"
  SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
