# A node drain takes workers one at a time; each drains its tasks on SIGTERM. (No budget for
# the coordinator: with one replica a budget either blocks every drain or allows it, and a
# restarted coordinator resumes its jobs.)
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: mural-worker
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: mural-worker
