# Not in kustomization.yaml: needs the Prometheus adapter (prometheus-community/prometheus-adapter)
# with a rule exposing the service's gauge as a pods metric, e.g.
#   - seriesQuery: 'trompe_queue_depth{namespace!="",pod!=""}'
#     resources: {overrides: {namespace: {resource: namespace}, pod: {resource: pod}}}
#     name: {as: "trompe_queue_depth"}
#     metricsQuery: 'avg_over_time(trompe_queue_depth{<<.LabelMatchers>>}[1m])'
# Then a pod with more than 2 renders waiting on average asks for more pods.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: trompe-queue-depth
spec:
  scaleTargetRef: {apiVersion: apps/v1, kind: Deployment, name: trompe}
  minReplicas: 2
  maxReplicas: 20
  metrics:
    - type: Pods
      pods:
        metric: {name: trompe_queue_depth}
        target: {type: AverageValue, averageValue: "2"}
