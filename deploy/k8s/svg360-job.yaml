# A catalogue as a Kubernetes Indexed Job: `completions` shards, `parallelism` of them at once.
# Each pod runs `svg360 batch --shard auto/N`: Kubernetes sets JOB_COMPLETION_INDEX (0..N-1) and
# N is given here, so the pods split the catalogue by a stable hash of each item's path and each
# writes its own ledger (batch.shard-I-of-N.jsonl) into the shared output volume. A pod that is
# retried resumes (--resume): items already ok are not run again.
#   kubectl apply -f deploy/k8s/svg360-job.yaml
#   kubectl wait --for=condition=complete job/svg360-catalogue --timeout=24h
#   then, in any pod or on a machine with the volume: svg360 batch-report /data/out
# Keep completions and the N in --shard auto/N equal. The image is deploy/Dockerfile's.
apiVersion: batch/v1
kind: Job
metadata:
  name: svg360-catalogue
  labels:
    app: svg360
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels:
        app: svg360
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: svg360
          image: svg360:latest
          imagePullPolicy: IfNotPresent
          args:
            - --threads=2
            - batch
            - /data/in
            - -o
            - /data/out
            - --shard
            - auto/8
            - --resume
            - --no-progress
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: svg360-data
