apiVersion: v1
kind: Service
metadata:
  name: trompe
  labels: {app.kubernetes.io/name: trompe}
spec:
  selector: {app.kubernetes.io/name: trompe}
  ports:
    - {name: http, port: 80, targetPort: http, protocol: TCP}
