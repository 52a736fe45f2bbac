# The gRPC-aware entry for every scene: one host name per scene, TLS at the edge and again to
# the server (GRPCS). A headset finds its scene's server by name: SCENE.mhg.example.org:443
# (mhg-xr --server robot-arm.mhg.example.org:443 --tls-ca CA --token-file FILE). HTTP/2
# streams are long-lived, so the timeouts are an hour, not the default minute.
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: mhg
  annotations:
    nginx.ingress.kubernetes.io/backend-protocol: GRPCS
    nginx.ingress.kubernetes.io/proxy-read-timeout: "3600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "3600"
spec:
  ingressClassName: nginx
  tls:
    - hosts: [robot-arm.mhg.example.org]
      secretName: mhg-edge-tls
  rules:
    - host: robot-arm.mhg.example.org
      http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service:
                name: mhg-robot-arm
                port: {name: grpc}
