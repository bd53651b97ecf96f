# A ClusterIP Service for ordinary clients, and a headless one whose DNS name resolves to
# every pod, so gRPC clients (dns:///taskseq-headless:50051, round_robin) balance per call
# rather than pinning one long-lived connection to one replica.
apiVersion: v1
kind: Service
metadata:
  name: taskseq
spec:
  selector:
    app.kubernetes.io/name: taskseq
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: v1
kind: Service
metadata:
  name: taskseq-headless
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: taskseq
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
