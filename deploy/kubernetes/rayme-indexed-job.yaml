# rayme on Kubernetes: an Indexed Job renders an image in N shares (one pod per completion
# index), then a second Job merges them. Both mount one ReadWriteMany volume holding the scene
# and the parts. Replace the image, the claim and the scene path; keep `completions`, and the
# N in the merge command, equal.
#
#   kubectl apply -f deploy/kubernetes/rayme-indexed-job.yaml
#   kubectl wait --for=condition=complete job/rayme-render --timeout=1h
#   kubectl apply -f deploy/kubernetes/rayme-merge-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: rayme-render
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: rayme
          image: registry.example.com/rayme:latest
          command: ["/bin/sh", "-c"]
          # JOB_COMPLETION_INDEX is set by Kubernetes for Indexed Jobs: 0 .. completions-1.
          args:
            - >-
              rayme render /data/scenes/samurai_monastry.obj
              --camera /data/scenes/monastery-view.json --width 1920 --height 1080 --aa adaptive
              --tiles "$JOB_COMPLETION_INDEX/4" --max-memory "$MEMORY_LIMIT"
              -o "/data/parts/part-$JOB_COMPLETION_INDEX-of-4.rpart" --quiet
          env:
            # The scene may refer only to files in its own folder.
            - name: RAYME_ASSET_ROOT
              value: /data/scenes
            # The container's memory limit in bytes: a scene estimated larger is refused up front.
            - name: MEMORY_LIMIT
              valueFrom:
                resourceFieldRef:
                  resource: limits.memory
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rayme-data
