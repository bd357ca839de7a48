# A sharded Lakewatch evaluation as a Kubernetes Indexed Job: pod k of 8 runs shard k
# (lakewatch evaluate --shard indexed/8, from JOB_COMPLETION_INDEX) in the image built
# from the Dockerfile and writes its partial result to a shared volume; a failed index is
# retried on its own (backoffLimitPerIndex, Kubernetes 1.29+). Merge when it completes:
#   kubectl apply -f scripts/cluster/evaluate-indexed-job.yaml
#   kubectl wait --for=condition=complete job/lakewatch-eval --timeout=2h
#   lakewatch merge /results/part-*.json --json /results/table4.json   (e.g. in a pod on the volume)
# Keep `completions` and the N of indexed/N equal.
apiVersion: batch/v1
kind: Job
metadata:
  name: lakewatch-eval
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: evaluate
          image: lakewatch:latest
          command: ["sh", "-c"]
          args:
            - >-
              exec /opt/lakewatch/build/lakewatch evaluate
              --config /opt/lakewatch/configs/eval/paper-table4.json
              --threads 1 --quiet --shard indexed/8
              --partial /results/part-${JOB_COMPLETION_INDEX}.json
          resources:
            requests: {cpu: "1", memory: "1Gi"}
            limits: {cpu: "1", memory: "2Gi"}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: lakewatch-results
