# The deploy/ launchers, each on its real engine.

# deploy/slurm/mural-cluster.sbatch on a one-node SLURM that the test starts (skips, saying
# why, where slurmctld/slurmd are missing or cannot start).
add_test(NAME slurm_launcher
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.py ${PROJECT_SOURCE_DIR}
    $<TARGET_FILE:mural> $<TARGET_FILE:mural-coordinator> $<TARGET_FILE:mural-worker>)
set_tests_properties(slurm_launcher PROPERTIES LABELS "slurm;system" SKIP_RETURN_CODE 77
  TIMEOUT 300 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# deploy/k8s on its real engine (label k8s): kubectl kustomize renders each overlay and
# every object it yields is validated against the Kubernetes OpenAPI schemas, offline, with
# the npm package kubernetes-models (tests/deploy/k8s/run; `npm ci` by
# scripts/setup-test-tools). Without kubectl, node or the packages the tests skip and say
# why.
set(k8s_run ${CMAKE_CURRENT_SOURCE_DIR}/k8s/run)
foreach(overlay dev prod dev-oneshot)
  add_test(NAME k8s_render_${overlay}
    COMMAND ${k8s_run} render deploy/k8s/overlays/${overlay}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endforeach()
# The check can fail: an object with a container port written as a string is refused.
add_test(NAME k8s_schema_rejects_a_string_port
  COMMAND ${k8s_run} invalid tests/deploy/k8s/testdata/broken-port.yaml containerPort
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(k8s_render_dev k8s_render_prod k8s_render_dev-oneshot
  k8s_schema_rejects_a_string_port PROPERTIES
  LABELS k8s SKIP_REGULAR_EXPRESSION "mural-test-skipped: ")

# The manifests' args, ports and probes run as the real daemons on loopback.
mural_cc_test(NAME deploy_k8s_args_test SRCS k8s_args_test.cc
  DEPS mural::base protobuf::libprotobuf gRPC::grpc++ absl::strings LABELS system k8s)
# (MURAL_BIN only because tests/common/mural_process.h's SimServer needs one.)
target_compile_definitions(deploy_k8s_args_test PRIVATE
  MURAL_BIN="$<TARGET_FILE:mural>"
  COORDINATOR_BIN="$<TARGET_FILE:mural-coordinator>"
  WORKER_BIN="$<TARGET_FILE:mural-worker>")
add_dependencies(deploy_k8s_args_test mural mural-coordinator mural-worker)

# deploy/container on its real engine (label container): the image built with podman
# (`--isolation chroot`, base from mmdebstrap), its filesystem exported and its binaries run
# under chroot, a coordinator and two workers each in a network namespace, the job's bytes
# those of the image's `mural run`. The first build on a machine compiles the project in
# the image (minutes); later ones reuse the base, podman's layers and the ccache volume.
add_test(NAME container_image
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/container_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(container_image PROPERTIES LABELS "container;system" SKIP_RETURN_CODE 77
  TIMEOUT 3000 RUN_SERIAL TRUE WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
