# Scale on CPU: renders are CPU-bound, so a busy pod is a hot one. The custom-metric variant
# (queue depth through the Prometheus adapter) is in hpa-queue-depth.yaml.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: trompe
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: trompe}
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Resource
      resource:
        name: cpu
        target: {type: Utilization, averageUtilization: 70}
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
