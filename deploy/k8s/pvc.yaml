# The roadmap cache, shared by the replicas (ReadWriteMany).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: taskseq-cache
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 20Gi
