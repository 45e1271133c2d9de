# `kubectl apply -f render-job.yaml`: an indexed Job of 8 pods, pod I renders shard I/8 of
# jobs.toml on a shared volume. Checked by tests/kubernetes.rs, never run against a cluster here.
apiVersion: batch/v1
kind: Job
metadata:
  name: vkshade-batch
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: registry.example.com/vkshade:latest
          workingDir: /work
          command: ["sh", "-c", "render --batch jobs.toml --shard $JOB_COMPLETION_INDEX/8"]
          env:
            - { name: LP_NUM_THREADS, value: "4" }
          resources:
            requests: { cpu: "4", memory: 2Gi }
          volumeMounts:
            - { name: work, mountPath: /work }
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: vkshade-work   # ReadWriteMany: jobs.toml, the scenes, the outputs
