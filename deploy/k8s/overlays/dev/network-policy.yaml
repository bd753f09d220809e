# Plaintext stays inside the namespace: the coordinator's port takes calls from pods of
# mural-dev only (`kubectl port-forward` does not pass through network policies, and the
# kubelet's probes are not filtered by them). Enforced where the cluster's network plugin
# implements NetworkPolicy.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: mural-coordinator-namespace-only
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: mural-coordinator
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector: {}
      ports:
        - protocol: TCP
          port: 7400
