# The coordinator's certificate (a kubernetes.io/tls Secret: tls.crt, tls.key; its
# subjectAltName must name mural-coordinator, the address workers dial) and the CA whose
# client certificates it accepts (ca.crt). Requests and limits: jobs live in memory while
# they run (bench/coordinator/job-memory), trials do not run here.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mural-coordinator
spec:
  template:
    spec:
      containers:
        - name: coordinator
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: tls
              mountPath: /etc/mural/tls
              readOnly: true
            - name: client-ca
              mountPath: /etc/mural/client-ca
              readOnly: true
      volumes:
        - name: tls
          secret:
            secretName: mural-coordinator-tls
            defaultMode: 0440
        - name: client-ca
          secret:
            secretName: mural-client-ca
            defaultMode: 0440
