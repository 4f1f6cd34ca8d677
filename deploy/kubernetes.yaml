# ssp on Kubernetes: a Deployment of the image built from ../Dockerfile, a Service in
# front of it, and a HorizontalPodAutoscaler on CPU.
#
#   docker build -t REGISTRY/ssp:TAG . && docker push REGISTRY/ssp:TAG
#   kubectl apply -f deploy/kubernetes.yaml
#   kubectl set image deployment/ssp ssp=REGISTRY/ssp:TAG
#
# Scale out with pods (the HPA), one uvicorn worker each: CPU requests then match what
# a pod can use, and the autoscaler sees one process per pod.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: ssp
  labels:
    app.kubernetes.io/name: ssp
spec:
  # no `replicas`: the HorizontalPodAutoscaler below owns the count
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: ssp
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: ssp
    spec:
      automountServiceAccountToken: false
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: ssp
          image: ssp:latest # placeholder: REGISTRY/ssp:TAG
          imagePullPolicy: IfNotPresent
          ports:
            - name: http
              containerPort: 8000
              protocol: TCP
          env:
            - name: SSP_WORKERS
              value: "1"
            # one CPU per pod: batches stay in the serving process; scale out with pods
            - name: SSP_BATCH_PROCESSES
              value: "1"
            - name: SSP_LOG_LEVEL
              value: info
            # above the idle timeout of the load balancer in front (often 60 s), so that
            # it never reuses a connection the server has just closed
            - name: SSP_KEEP_ALIVE_S
              value: "75"
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          resources:
            requests:
              cpu: 500m
              memory: 512Mi
            limits:
              cpu: "1"
              memory: 1Gi
          livenessProbe:
            httpGet:
              path: /livez
              port: 8000
            initialDelaySeconds: 10
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: 8000
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 2
          lifecycle:
            preStop:
              # keep serving while the endpoint is taken out of the load balancer
              exec:
                command: ["python", "-c", "import time; time.sleep(5)"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        # the root filesystem is read-only; Python's tempfile and multiprocessing want /tmp
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
---
apiVersion: v1
kind: Service
metadata:
  name: ssp
  labels:
    app.kubernetes.io/name: ssp
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: ssp
  ports:
    - name: http
      port: 80
      targetPort: 8000
      protocol: TCP
---
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: ssp
  labels:
    app.kubernetes.io/name: ssp
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: ssp
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
