# The render service: each pod one `trompe serve` with workers sized from its CPU limit (the
# process reads the cgroup's quota and prints "N usable CPUs ... N workers, LP_NUM_THREADS=0").
apiVersion: apps/v1
kind: Deployment
metadata:
  name: trompe
  labels: {app.kubernetes.io/name: trompe}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: trompe}
  template:
    metadata:
      labels: {app.kubernetes.io/name: trompe}
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # Drain: on SIGTERM /readyz turns 503 "draining" at once and the listener stays open for
      # --drain-grace-ms (endpoints are removed meanwhile); then in-flight and queued renders finish
      # (each at most --deadline-ms) and the process exits 0. 10 s grace + 30 s deadline + margin.
      terminationGracePeriodSeconds: 50
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: trompe
          image: trompe:0.2.0
          imagePullPolicy: IfNotPresent
          args: ["serve", "--host", "0.0.0.0", "--port", "8080", "--drain-grace-ms", "10000", "--deadline-ms", "30000"]
          env:
            - {name: XDG_CACHE_HOME, value: /tmp}  # Mesa's shader cache; the root file system is read-only
          ports:
            - {name: http, containerPort: 8080, protocol: TCP}
          resources:
            # llvmpipe renders on the CPU: a render's speed is the pod's CPU. Requests = limits keeps
            # the pod in the Guaranteed class (no CPU throttling surprises, not first to be evicted).
            requests: {cpu: "2", memory: 2Gi}
            limits: {cpu: "2", memory: 2Gi}
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 2
            timeoutSeconds: 2
            failureThreshold: 1
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          startupProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 1
            failureThreshold: 60
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
      volumes:
        - name: tmp
          emptyDir: {medium: Memory, sizeLimit: 64Mi}
