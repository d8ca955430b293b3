# The ppj namespace; every object in deploy/k8s lives in it (the cache tier resolves ppj-replicas.ppj.svc...).
apiVersion: v1
kind: Namespace
metadata:
  name: ppj
  labels:
    app.kubernetes.io/part-of: ppj
