# The workers' client certificate and the CA of the coordinator's certificate, in one
# Secret (tls.crt, tls.key, ca.crt: the keys cert-manager writes). Requests equal to
# limits in whole CPUs (Guaranteed QoS): --threads auto then runs exactly that many trial
# threads, each on a core of its own.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mural-worker
spec:
  template:
    spec:
      containers:
        - name: worker
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
            limits:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: tls
              mountPath: /etc/mural/tls
              readOnly: true
      volumes:
        - name: tls
          secret:
            secretName: mural-worker-tls
            defaultMode: 0440
