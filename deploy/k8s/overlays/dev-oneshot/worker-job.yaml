# The workers of one run as an Indexed Job. Each pod exits 0 by itself once the
# coordinator has had no task for it for two minutes and it holds nothing
# (--exit-when-idle=120), so the Job completes when the queue stays empty after the run.
# Submit the job within those two minutes of the pods starting (or raise the value), and
# note that a pause between two jobs longer than that ends the pods too.
# `kubectl delete job mural-worker-oneshot` ends a run early: each pod then gets SIGTERM,
# finishes and reports what it runs, and exits 0. activeDeadlineSeconds bounds a run that
# is forgotten.
apiVersion: batch/v1
kind: Job
metadata:
  name: mural-worker-oneshot
  namespace: mural-dev
  labels:
    app.kubernetes.io/name: mural-worker
    app.kubernetes.io/component: worker
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 3
  maxFailedIndexes: 4
  activeDeadlineSeconds: 86400
  ttlSecondsAfterFinished: 3600
  template:
    metadata:
      labels:
        app.kubernetes.io/name: mural-worker
        app.kubernetes.io/component: worker
    spec:
      restartPolicy: Never  # backoffLimitPerIndex counts failed pods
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
            - --name=oneshot-$(WORKER_INDEX)
            - --exit-when-idle=120
          env:
            - name: WORKER_INDEX
              valueFrom:
                fieldRef:
                  fieldPath: metadata.annotations['batch.kubernetes.io/job-completion-index']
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
        - name: tokens
          secret:
            secretName: mural-tokens
            defaultMode: 0440
            items:
              - key: worker.token
                path: worker.token
