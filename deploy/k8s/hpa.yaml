# More replicas when solves keep the CPUs busy.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: taskseq
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: taskseq
  minReplicas: 2
  maxReplicas: 8
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
