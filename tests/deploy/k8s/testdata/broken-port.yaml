# Valid but for one thing each: a container port written as a string. The schema check
# must reject both, naming containerPort, or it could not fail at all.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: broken-worker
spec:
  selector:
    matchLabels:
      app.kubernetes.io/name: broken-worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: broken-worker
    spec:
      containers:
        - name: worker
          image: mural-cluster:0.1.0
          ports:
            - containerPort: "7400"
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: broken-coordinator
spec:
  serviceName: broken
  selector:
    matchLabels:
      app.kubernetes.io/name: broken-coordinator
  template:
    metadata:
      labels:
        app.kubernetes.io/name: broken-coordinator
    spec:
      containers:
        - name: coordinator
          image: mural-cluster:0.1.0
          ports:
            - name: grpc
              containerPort: "7400"
