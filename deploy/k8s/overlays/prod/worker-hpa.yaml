# An example: busy workers run every core flat out, idle ones (an empty queue) use almost
# none, so CPU utilization says whether more workers would have work. Scale-down waits 10
# minutes, so the gaps between a job's phases do not send workers away.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: mural-worker
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: mural-worker
  minReplicas: 2
  maxReplicas: 32
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 80
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 600
