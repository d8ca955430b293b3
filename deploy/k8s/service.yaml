# The ppj service replicas: stateless `ppj serve` pods (image from the repository's Dockerfile), each with its own
# in-process cache, behind two Services: `ppj` (ClusterIP, for clients that want no shared cache) and
# `ppj-replicas` (headless: one DNS record per ready pod, which the nginx cache tier balances over).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ppj
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service, app.kubernetes.io/part-of: ppj}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service}
  strategy:
    type: RollingUpdate
    rollingUpdate: {maxUnavailable: 0, maxSurge: 1}
  template:
    metadata:
      labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service, app.kubernetes.io/part-of: ppj}
    spec:
      # SIGTERM: responses under way finish, stalled ones are closed at PPJ_SHUTDOWN_TIMEOUT, exit 0. preStop's
      # 5 s sleep comes first (the endpoints drop the pod meanwhile): 5 + 20 s ends inside the 30 s grace period.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: ppj
          image: ppj:0.1.0  # built from the Dockerfile and pushed to your registry
          imagePullPolicy: IfNotPresent
          ports:
            - {name: http, containerPort: 8000, protocol: TCP}
          env:
            - {name: PPJ_PORT, value: "8000"}
            - {name: PPJ_BACKEND, value: auto}
            # The in-process cache. Memory (docs/HTTP.md, Bounds): idle ~115 MiB + this + PPJ_MAX_STREAMS x 8 MiB
            # (16 x 8 = 128 MiB here) + 1 MiB a connection (a few, behind the cache tier) + the core's spare buffers
            # (PPJ_SPARE_BYTES, 64 MiB): under the 1 Gi limit.
            - {name: PPJ_CACHE_BYTES, value: 512MiB}
            - {name: PPJ_MAX_COUNT, value: "16777216"}
            - {name: PPJ_MAX_STREAMS, value: "16"}
            - {name: PPJ_SHUTDOWN_TIMEOUT, value: "20"}
            - {name: PPJ_ACCESS_LOG, value: "0"}
          args: []  # the image's CMD: ppj serve --host 0.0.0.0
          startupProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 2
            failureThreshold: 30
          readinessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          lifecycle:
            preStop:
              exec: {command: ["sleep", "5"]}
          resources:
            requests: {cpu: "1", memory: 768Mi}
            limits: {memory: 1Gi}
            # On GPU nodes (NVIDIA device plugin), add: limits: {nvidia.com/gpu: 1} and the env
            # NVIDIA_DRIVER_CAPABILITIES=compute,utility,graphics (see docs/DEPLOY.md).
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: [ALL]}
          volumeMounts:
            - {name: tmp, mountPath: /tmp}
            - {name: cache, mountPath: /home/ppj/.cache}  # Mesa's shader cache
      volumes:
        - name: tmp
          emptyDir: {sizeLimit: 64Mi}
        - name: cache
          emptyDir: {sizeLimit: 256Mi}
---
apiVersion: v1
kind: Service
metadata:
  name: ppj
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/part-of: ppj}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service}
  ports:
    - {name: http, port: 8000, targetPort: http, protocol: TCP}
---
apiVersion: v1
kind: Service
metadata:
  name: ppj-replicas
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/part-of: ppj}
spec:
  clusterIP: None
  selector: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service}
  ports:
    - {name: http, port: 8000, targetPort: http, protocol: TCP}
---
# Keep at least two replicas through voluntary disruptions (node drains, upgrades).
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: ppj
  namespace: ppj
spec:
  minAvailable: 2
  selector:
    matchLabels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: service}
