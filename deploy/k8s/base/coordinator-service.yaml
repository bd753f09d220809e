# Where workers and users reach the coordinator (gRPC on 7400). The health port (7401) is
# for the kubelet's probes only and is not part of the Service.
apiVersion: v1
kind: Service
metadata:
  name: mural-coordinator
  labels:
    app.kubernetes.io/name: mural-coordinator
    app.kubernetes.io/component: coordinator
spec:
  selector:
    app.kubernetes.io/name: mural-coordinator
  ports:
    - name: grpc
      port: 7400
      targetPort: grpc
      appProtocol: grpc
---
# The StatefulSet's governing Service (stable pod DNS name); clients use the one above.
apiVersion: v1
kind: Service
metadata:
  name: mural-coordinator-pods
  labels:
    app.kubernetes.io/name: mural-coordinator
    app.kubernetes.io/component: coordinator
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: mural-coordinator
  ports:
    - name: grpc
      port: 7400
      targetPort: grpc
