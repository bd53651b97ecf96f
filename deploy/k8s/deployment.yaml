# taskseq-server replicas. They share nothing but the cache volume: any replica can rebuild
# any workspace from its content hash, and cache files are written atomically under
# content-hash names, so replicas writing the same file write the same bytes.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: taskseq
  labels:
    app.kubernetes.io/name: taskseq
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: taskseq
  template:
    metadata:
      labels:
        app.kubernetes.io/name: taskseq
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      terminationGracePeriodSeconds: 30
      containers:
        - name: taskseq-server
          image: taskseq:latest
          ports:
            - name: grpc
              containerPort: 50051
          env:
            - name: TASKSEQ_LISTEN
              value: "0.0.0.0:50051"
            - name: TASKSEQ_CACHE_DIR
              value: /var/cache/taskseq
            - name: TASKSEQ_MAX_CONCURRENT
              value: "2"
            - name: TASKSEQ_MEMORY_MB
              value: "2048"
            # Cache + concurrent solves x per-job memory stays under the container's limit,
            # so a big job is refused (RESOURCE_EXHAUSTED) before the kernel kills the pod.
            - name: TASKSEQ_MAX_JOB_MEMORY_MB
              value: "768"
            - name: TASKSEQ_MAX_JOB_S
              value: "600"
            - name: TASKSEQ_GRACE_S
              value: "20"
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
          livenessProbe:
            grpc:
              port: 50051
            initialDelaySeconds: 10
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests:
              cpu: "2"
              memory: 3Gi
            limits:
              memory: 4Gi
          volumeMounts:
            - name: cache
              mountPath: /var/cache/taskseq
      volumes:
        - name: cache
          persistentVolumeClaim:
            claimName: taskseq-cache
