# Workers: stateless, as many as the cluster has room for. One trial thread per core of
# the container's CPU limit (--threads auto reads the cgroup quota), so a worker is never
# throttled by running more threads than it may use. SIGTERM: no new leases, what is
# running finishes and is reported, then exit 0 (tasks take well under a second; the grace
# period leaves room for the report's retries).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mural-worker
  labels:
    app.kubernetes.io/name: mural-worker
    app.kubernetes.io/component: worker
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: mural-worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mural-worker
        app.kubernetes.io/component: worker
    spec:
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: worker
          image: mural-cluster
          command: ["mural-worker"]
          args:
            - --coordinator=mural-coordinator:7400
            - --token-file=/etc/mural/tokens/worker.token
            - --threads=auto
          volumeMounts:
            - name: tokens
              mountPath: /etc/mural/tokens
              readOnly: true
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        # Only the worker token: a worker never holds the user token.
        - name: tokens
          secret:
            secretName: mural-tokens
            defaultMode: 0440
            items:
              - key: worker.token
                path: worker.token
