# Nothing in the namespace talks to anything unless a policy below lets it.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: default-deny
spec:
  podSelector: {}
  policyTypes: ["Ingress", "Egress"]
---
# The coordinator's gRPC port, from the workers and from users: pods in namespaces labelled
# mural-cluster/client=true (`kubectl port-forward` does not pass through policies). The
# health port takes the kubelet's probes, which network policies do not filter.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: mural-coordinator-ingress
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: mural-coordinator
  policyTypes: ["Ingress"]
  ingress:
    - from:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: mural-worker
        - namespaceSelector:
            matchLabels:
              mural-cluster/client: "true"
      ports:
        - protocol: TCP
          port: 7400
---
# Workers reach the coordinator, and DNS to find it; nothing else.
apiVersion: networking.k8s.io/v1
kind: NetworkPolicy
metadata:
  name: mural-worker-egress
spec:
  podSelector:
    matchLabels:
      app.kubernetes.io/name: mural-worker
  policyTypes: ["Egress"]
  egress:
    - to:
        - podSelector:
            matchLabels:
              app.kubernetes.io/name: mural-coordinator
      ports:
        - protocol: TCP
          port: 7400
    - to:
        - namespaceSelector:
            matchLabels:
              kubernetes.io/metadata.name: kube-system
          podSelector:
            matchLabels:
              k8s-app: kube-dns
      ports:
        - protocol: UDP
          port: 53
        - protocol: TCP
          port: 53
