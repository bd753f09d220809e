# prod: TLS on the coordinator's port with client certificates required, tokens and
# certificates from Secrets the operator creates (docs/deploy.md#kubernetes), requests and
# limits, a PodDisruptionBudget and an HPA for the workers, and a default-deny
# NetworkPolicy that lets workers and users reach the coordinator and nothing else.
#   kubectl kustomize deploy/k8s/overlays/prod
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: mural
resources:
  - namespace.yaml
  - ../../base
  - network-policy.yaml
  - worker-pdb.yaml
  - worker-hpa.yaml
patches:
  - path: coordinator.yaml
  - path: worker.yaml
  - target:
      kind: StatefulSet
      name: mural-coordinator
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --tls-cert=/etc/mural/tls/tls.crt
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --tls-key=/etc/mural/tls/tls.key
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --client-ca=/etc/mural/client-ca/ca.crt
      - op: replace
        path: /spec/volumeClaimTemplates/0/spec/resources/requests/storage
        value: 20Gi
  - target:
      kind: Deployment
      name: mural-worker
    patch: |-
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --tls-ca=/etc/mural/tls/ca.crt
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --tls-cert=/etc/mural/tls/tls.crt
      - op: add
        path: /spec/template/spec/containers/0/args/-
        value: --tls-key=/etc/mural/tls/tls.key
      # The HPA owns the number of workers.
      - op: remove
        path: /spec/replicas
