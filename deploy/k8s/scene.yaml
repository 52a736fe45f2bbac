# One mhg-server for one scene: the scene "robot-arm" (make another with
#   deploy/k8s/new-scene.sh NAME > NAME.yaml
# ). A server owns its scene's control state, so a scene is one replica with its journal on a
# volume; scale out by scenes, not by replicas. Clients reach it through the gRPC-aware
# ingress in ingress.yaml at robot-arm.mhg.example.org:443.
#
# Secrets it expects (made by the operator, not here):
#   mhg-tls     tls.crt / tls.key for this server (the ingress re-encrypts to it), ca.crt
#   mhg-tokens  auth: the token file (mhg-server --add-token NAME --role ROLE --auth auth)
# Resources: from docs/BENCHMARKS.md ("Serving at scale"): the step and the streams of 1000
# clients at 90 Hz on the 64-node scene; memory from the soak (RSS 223 MB at 30K Gaussians).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: mhg-robot-arm-state
  labels: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests: {storage: 1Gi}
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: mhg-robot-arm
  labels: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
spec:
  replicas: 1
  strategy: {type: Recreate}  # one writer of the journal at a time
  selector:
    matchLabels: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
  template:
    metadata:
      labels: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
    spec:
      securityContext: {runAsNonRoot: true, runAsUser: 10001, fsGroup: 10001}
      terminationGracePeriodSeconds: 10
      containers:
        - name: mhg-server
          image: mhg-server:latest
          args:
            - --scene=robot_arm
            - --listen=0.0.0.0:50051
            - --tls-cert=/tls/tls.crt
            - --tls-key=/tls/tls.key
            - --auth=/tokens/auth
            - --state=/state
            - --cache=/state/cache
            - --max-clients=2048
          ports:
            - {name: grpc, containerPort: 50051, protocol: TCP}
          # Kubernetes' own gRPC probe speaks plain text only; this server speaks TLS, so the
          # probes run mhg-ctl (health needs no token). NOT_SERVING from the start of a
          # shutdown takes the pod out of the service before its streams end.
          readinessProbe:
            exec:
              command: [mhg-ctl, --server=127.0.0.1:50051, --tls-ca=/tls/ca.crt, --tls-server-name=mhg-robot-arm,
                        --timeout=2, health]
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            exec:
              command: [mhg-ctl, --server=127.0.0.1:50051, --tls-ca=/tls/ca.crt, --tls-server-name=mhg-robot-arm,
                        --timeout=5, health]
            initialDelaySeconds: 120  # a built-in scene fits its networks on the first start
            periodSeconds: 20
            failureThreshold: 3
          resources:
            requests: {cpu: 1500m, memory: 512Mi}
            limits: {memory: 1Gi}
          volumeMounts:
            - {name: tls, mountPath: /tls, readOnly: true}
            - {name: tokens, mountPath: /tokens, readOnly: true}
            - {name: state, mountPath: /state}
      volumes:
        - name: tls
          secret: {secretName: mhg-tls}
        - name: tokens
          secret: {secretName: mhg-tokens}
        - name: state
          persistentVolumeClaim: {claimName: mhg-robot-arm-state}
---
apiVersion: v1
kind: Service
metadata:
  name: mhg-robot-arm
  labels: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
spec:
  selector: {app.kubernetes.io/name: mhg-server, mhg.scene: robot-arm}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc, appProtocol: grpc}
