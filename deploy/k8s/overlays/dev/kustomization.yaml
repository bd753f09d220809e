# dev: one coordinator and two workers in the namespace mural-dev, plaintext gRPC inside
# the namespace (tokens still required). For a test cluster (kind, minikube), not for a
# network others share: use prod there.
#   kubectl kustomize deploy/k8s/overlays/dev
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: mural-dev
resources:
  - namespace.yaml
  - ../../base
  - network-policy.yaml
replicas:
  - name: mural-worker
    count: 2
patches:
  # The coordinator refuses plaintext beyond loopback unless told.
  - target:
      kind: StatefulSet
      name: mural-coordinator
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --allow-insecure
