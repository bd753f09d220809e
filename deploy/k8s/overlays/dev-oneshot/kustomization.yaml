# dev-oneshot: dev with the workers as an Indexed Job instead of a Deployment, for one run
# on nodes borrowed for it: N pods named by their index, no restart once a pod has ended.
#   kubectl kustomize deploy/k8s/overlays/dev-oneshot
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: mural-cluster
resources:
  - ../dev
  - worker-job.yaml
patches:
  - patch: |-
      $patch: delete
      apiVersion: apps/v1
      kind: Deployment
      metadata:
        name: mural-worker
