# Batch rendering with no coordinator: an Indexed Job whose pods each render their share of the
# same folder (`trompe render --shard COUNT` takes its index from JOB_COMPLETION_INDEX; the list
# is sorted, so COUNT pods render every scene exactly once). Scenes in, PNGs out, on shared volumes.
apiVersion: batch/v1
kind: Job
metadata:
  name: trompe-batch
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      containers:
        - name: render
          image: trompe:0.2.0
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c"]
          # The shard count must equal .spec.completions.
          args: ["exec trompe render /scenes/*.json --shard 4 -o /out"]
          resources:
            requests: {cpu: "1", memory: 1Gi}
            limits: {cpu: "1", memory: 1Gi}
          securityContext:
            allowPrivilegeEscalation: false
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: scenes, mountPath: /scenes, readOnly: true}
            - {name: out, mountPath: /out}
      volumes:
        - name: scenes
          persistentVolumeClaim: {claimName: trompe-scenes}
        - name: out
          persistentVolumeClaim: {claimName: trompe-output}
