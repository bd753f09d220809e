# MuRAL Cluster on Kubernetes: the parts every overlay shares. Not meant to be applied
# alone: overlays/dev (plaintext inside its namespace) and overlays/prod (TLS, limits,
# NetworkPolicy) say how the coordinator is reached. See docs/deploy.md#kubernetes.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
labels:
  - pairs:
      app.kubernetes.io/part-of: mural-cluster
resources:
  - coordinator-service.yaml
  - coordinator-statefulset.yaml
  - worker-deployment.yaml
# The image deploy/container/build makes; an overlay (or `kustomize edit set image`) points
# it at a registry.
images:
  - name: mural-cluster
    newName: mural-cluster
    newTag: 0.1.0
