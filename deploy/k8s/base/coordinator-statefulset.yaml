# The coordinator: one process, the only writer of its SQLite file, kept on a
# ReadWriteOnce volume. A StatefulSet (not a Deployment) because an update must stop the
# old pod before the new one mounts the volume; the new one resumes every unfinished job
# from the file (docs/coordinator.md, "Restart"), and workers keep their finished results
# and register again by themselves.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mural-coordinator
  labels:
    app.kubernetes.io/name: mural-coordinator
    app.kubernetes.io/component: coordinator
spec:
  replicas: 1  # never more: one database, one writer
  serviceName: mural-coordinator-pods
  selector:
    matchLabels:
      app.kubernetes.io/name: mural-coordinator
  updateStrategy:
    type: RollingUpdate
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mural-coordinator
        app.kubernetes.io/component: coordinator
    spec:
      # preStop (5 s) + the gRPC drain (2 s) + joining the job threads, with room to spare.
      terminationGracePeriodSeconds: 60
      automountServiceAccountToken: false
      enableServiceLinks: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: coordinator
          image: mural-cluster
          command: ["mural-coordinator"]
          args:
            - --listen=0.0.0.0:7400
            # Plaintext, health service only: the kubelet's gRPC probes send no token and
            # speak no TLS (docs/deploy.md#kubernetes).
            - --health-listen=0.0.0.0:7401
            # HTTP (/metrics, docs/monitoring.md) is not exposed by these manifests yet, and
            # its default port, 7401, is the health port here.
            - --http-listen=off
            - --db=/var/lib/mural/mural.db
            - --user-token-file=/etc/mural/tokens/user.token
            - --worker-token-file=/etc/mural/tokens/worker.token
          ports:
            - name: grpc
              containerPort: 7400
            - name: health
              containerPort: 7401
          # Resuming many jobs from a large database may take a while before it serves.
          startupProbe:
            grpc:
              port: 7401
            periodSeconds: 2
            failureThreshold: 150
          readinessProbe:
            grpc:
              port: 7401
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 7401
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            # Leave the Service's endpoints before SIGTERM, so no new call lands on a
            # server that is stopping.
            preStop:
              sleep:
                seconds: 5
          volumeMounts:
            - name: state
              mountPath: /var/lib/mural
            - name: tokens
              mountPath: /etc/mural/tokens
              readOnly: true
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        # Created by the user: docs/deploy.md#kubernetes.
        - name: tokens
          secret:
            secretName: mural-tokens
            defaultMode: 0440
  volumeClaimTemplates:
    - metadata:
        name: state
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests:
            storage: 1Gi
