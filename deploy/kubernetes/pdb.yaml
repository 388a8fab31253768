apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: trompe
spec:
  minAvailable: 1
  selector:
    matchLabels: {app.kubernetes.io/name: trompe}
