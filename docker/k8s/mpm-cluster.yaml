# mpm-service on Kubernetes: three mpmd as a StatefulSet (stable names mpmd-0..2, a volume
# per pod, so a pod that comes back has its sessions again), a headless Service that gives
# each pod its DNS name (mpmd-0.mpmd), and the HAProxy front as a Deployment behind the
# Service clients use (mpm:50051). Build and push the image (docker/Dockerfile) and set
# `image:` below to it.
#
#   kubectl apply -f docker/k8s/mpm-cluster.yaml
#   kubectl port-forward svc/mpm 50051:50051 &
#   mpmctl --server 127.0.0.1:50051 submit scenes/default.json --watch --out out/default
#
# docker/haproxy/mpm-front.cfg names three nodes; for more replicas add MPM_NODE4_* and the
# matching lines there. Tokens: mount the same --auth-tokens file (a Secret) into every mpmd
# pod; TLS at the front: mount a Secret with certificate + key and set MPM_FRONT_CERT.
apiVersion: v1
kind: Service
metadata:
  name: mpmd
  labels: {app: mpmd}
spec:
  clusterIP: None            # headless: DNS names mpmd-0.mpmd, mpmd-1.mpmd, mpmd-2.mpmd
  publishNotReadyAddresses: true   # a draining pod's sessions stay reachable by name
  selector: {app: mpmd}
  ports:
    - {name: grpc, port: 50051}
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: mpmd
spec:
  serviceName: mpmd
  replicas: 3
  podManagementPolicy: Parallel
  selector:
    matchLabels: {app: mpmd}
  template:
    metadata:
      labels: {app: mpmd}
    spec:
      terminationGracePeriodSeconds: 60
      securityContext: {fsGroup: 10001}
      containers:
        - name: mpmd
          image: mpm-service:latest
          env:
            - name: POD_NAME
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
          # The same peer list for every pod; each skips its own name.
          args: ["--node-id", "$(POD_NAME)",
                 "--peers", "mpmd-0=mpmd-0.mpmd:50051,mpmd-1=mpmd-1.mpmd:50051,mpmd-2=mpmd-2.mpmd:50051",
                 "--on-shutdown", "finish"]
          ports:
            - {name: grpc, containerPort: 50051}
          readinessProbe:            # grpc.health.v1: NOT_SERVING while draining
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            tcpSocket: {port: 50051}
            periodSeconds: 10
          volumeMounts:
            - {name: data, mountPath: /data}
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: [ReadWriteOnce]
        resources:
          requests: {storage: 10Gi}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mpm-front
spec:
  replicas: 1
  selector:
    matchLabels: {app: mpm-front}
  template:
    metadata:
      labels: {app: mpm-front}
    spec:
      containers:
        - name: haproxy
          image: mpm-service:latest
          command: ["haproxy", "-db", "-f", "/etc/mpm/mpm-front.cfg"]
          env:
            - {name: MPM_FRONT_BIND, value: "0.0.0.0:50051"}
            - {name: MPM_NODE1_NAME, value: mpmd-0}
            - {name: MPM_NODE1_ADDR, value: "mpmd-0.mpmd:50051"}
            - {name: MPM_NODE2_NAME, value: mpmd-1}
            - {name: MPM_NODE2_ADDR, value: "mpmd-1.mpmd:50051"}
            - {name: MPM_NODE3_NAME, value: mpmd-2}
            - {name: MPM_NODE3_ADDR, value: "mpmd-2.mpmd:50051"}
            - {name: MPM_CHECK_PATH, value: "/usr/local/bin:/usr/bin:/bin"}
          ports:
            - {name: grpc, containerPort: 50051}
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
---
apiVersion: v1
kind: Service
metadata:
  name: mpm
spec:
  selector: {app: mpm-front}
  ports:
    - {name: grpc, port: 50051, targetPort: 50051}
