# The cache tier: nginx (deploy/nginx.conf, adapted) in front of the ppj replicas, with its cache on an emptyDir.
# Each cache pod keeps its own cache: a sequence is generated at most once per cache pod. For one shared cache run
# a single replica, or put a URI-hashing load balancer in front of several.
# nginx >= 1.27.3 is needed for `server ... resolve` in the upstream block.
apiVersion: v1
kind: ConfigMap
metadata:
  name: ppj-nginx
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache, app.kubernetes.io/part-of: ppj}
data:
  nginx.conf: |
    worker_processes auto;
    pid /tmp/nginx.pid;
    error_log /dev/stderr warn;

    events {
        worker_connections 4096;
    }

    http {
        log_format ppj '$remote_addr [$time_local] "$request" $status $body_bytes_sent '
                       'cache=$upstream_cache_status upstream=$upstream_addr '
                       'upstream_status=$upstream_status rt=$request_time';
        access_log /dev/stdout ppj;

        sendfile on;
        tcp_nopush on;
        keepalive_timeout 65s;
        # Requests are small GETs: a long URI or a large header is refused by nginx before it reaches a replica.
        client_max_body_size 1k;
        large_client_header_buffers 4 16k;
        # Slow or stalled clients are cut off here, before they reach a replica (which also has its own
        # PPJ_REQUEST_TIMEOUT, PPJ_SEND_TIMEOUT and PPJ_MAX_HEAD_BYTES).
        client_header_timeout 10s;
        client_body_timeout 10s;
        send_timeout 60s;

        client_body_temp_path /var/cache/nginx/ppj-body-temp;
        proxy_temp_path /var/cache/nginx/ppj-proxy-temp;
        fastcgi_temp_path /var/cache/nginx/ppj-fastcgi-temp;
        uwsgi_temp_path /var/cache/nginx/ppj-uwsgi-temp;
        scgi_temp_path /var/cache/nginx/ppj-scgi-temp;

        # The shared cache: keys in 32 MiB of shared memory (about 250k entries), bodies on disk up to max_size,
        # least-recently-used entries evicted beyond it. Size max_size to the working set of (seed, count) pairs.
        proxy_cache_path /var/cache/nginx/ppj levels=1:2 keys_zone=ppj:32m max_size=8g inactive=30d use_temp_path=off;

        # The request rate per client address, bounded here at the edge (the service itself has no rate setting):
        # beyond rate plus burst a client gets 429 with a problem+json body. Tune both to the expected clients.
        limit_req_zone $binary_remote_addr zone=ppj_rate:16m rate=100r/s;
        limit_req_status 429;

        # The replicas: every ready pod behind the headless Service, re-resolved as pods come and go.
        resolver kube-dns.kube-system.svc.cluster.local valid=10s ipv6=off;
        upstream ppj_replicas {
            zone ppj_replicas 256k;
            server ppj-replicas.ppj.svc.cluster.local:8000 resolve max_fails=1 fail_timeout=5s;
            keepalive 32;
        }

        server {
            listen 8080;

            error_page 429 = @too_many_requests;
            location @too_many_requests {
                default_type application/problem+json;
                add_header Retry-After 1 always;
                return 429 '{"type":"about:blank","title":"Too Many Requests","status":429,"detail":"request rate above the limit per client of this cache tier; retry after a second"}';
            }

            # nginx's own liveness, for a load balancer or a probe in front of this tier.
            location = /nginx-healthz {
                access_log off;
                default_type text/plain;
                return 200 "ok\n";
            }

            # Per-replica figures (cache counters, device): never cached, so each answer is a live one.
            location ~ ^/(healthz|metrics|v1/info)$ {
                proxy_pass http://ppj_replicas;
                proxy_http_version 1.1;
                proxy_set_header Connection "";
                proxy_set_header Host $host;
                proxy_next_upstream error timeout http_502 http_503;
                proxy_cache off;
                add_header X-Upstream $upstream_addr always;
            }

            location / {
                proxy_pass http://ppj_replicas;
                proxy_http_version 1.1;
                proxy_set_header Connection "";
                proxy_set_header Host $host;
                proxy_set_header X-Forwarded-For $proxy_add_x_forwarded_for;
                proxy_connect_timeout 2s;
                proxy_read_timeout 120s;

                # Failover: a replica that refuses, times out, or answers 502/503 is skipped and the request goes to
                # the next one (GET and HEAD only, which is all this service has).
                proxy_next_upstream error timeout http_502 http_503;
                proxy_next_upstream_tries 3;
                proxy_next_upstream_timeout 60s;

                limit_req zone=ppj_rate burst=200 nodelay;

                proxy_cache ppj;
                # The full URI, query string included; Vary: Accept from the replica adds the variant where it applies.
                proxy_cache_key $request_uri;
                proxy_cache_methods GET HEAD;
                # A burst of identical misses: one request goes to a replica, the rest wait for its answer.
                proxy_cache_lock on;
                proxy_cache_lock_timeout 120s;
                proxy_cache_lock_age 120s;
                # Responses carry Cache-Control: immutable, max-age=31536000, which nginx honours; errors carry no
                # caching headers and are never stored, so a failed generation cannot poison the cache.
                proxy_cache_valid 200 30d;
                proxy_cache_revalidate on;
                proxy_cache_use_stale error timeout updating http_502 http_503;
                proxy_buffering on;
                proxy_max_temp_file_size 1024m;
                add_header X-Cache-Status $upstream_cache_status always;
            }
        }
    }
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ppj-cache
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache, app.kubernetes.io/part-of: ppj}
spec:
  replicas: 2
  selector:
    matchLabels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache}
  template:
    metadata:
      labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache, app.kubernetes.io/part-of: ppj}
      annotations:
        # Change this (e.g. to a hash of the ConfigMap) to roll the pods when the config changes.
        ppj/config-revision: "1"
    spec:
      terminationGracePeriodSeconds: 30
      containers:
        - name: nginx
          image: nginx:1.27
          args: ["nginx", "-c", "/etc/ppj-nginx/nginx.conf", "-g", "daemon off;"]
          ports:
            - {name: http, containerPort: 8080, protocol: TCP}
          readinessProbe:
            httpGet: {path: /nginx-healthz, port: http}
            periodSeconds: 5
          livenessProbe:
            httpGet: {path: /nginx-healthz, port: http}
            periodSeconds: 10
          lifecycle:
            preStop:
              exec: {command: ["nginx", "-c", "/etc/ppj-nginx/nginx.conf", "-s", "quit"]}
          resources:
            requests: {cpu: 500m, memory: 256Mi}
            limits: {memory: 512Mi}
          volumeMounts:
            - {name: config, mountPath: /etc/ppj-nginx, readOnly: true}
            - {name: cache, mountPath: /var/cache/nginx}
      volumes:
        - name: config
          configMap: {name: ppj-nginx}
        - name: cache
          # Holds proxy_cache_path (max_size=8g) and the temp files; keep sizeLimit above max_size.
          emptyDir: {sizeLimit: 10Gi}
---
# The address clients use. Expose it with an Ingress or change the type to LoadBalancer.
apiVersion: v1
kind: Service
metadata:
  name: ppj-cache
  namespace: ppj
  labels: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache, app.kubernetes.io/part-of: ppj}
spec:
  type: ClusterIP
  selector: {app.kubernetes.io/name: ppj, app.kubernetes.io/component: cache}
  ports:
    - {name: http, port: 80, targetPort: http, protocol: TCP}
