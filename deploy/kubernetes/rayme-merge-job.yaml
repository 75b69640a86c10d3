# Merges the parts of deploy/kubernetes/rayme-indexed-job.yaml once that Job is complete.
apiVersion: batch/v1
kind: Job
metadata:
  name: rayme-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: rayme
          image: registry.example.com/rayme:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              rayme merge /data/parts/part-0-of-4.rpart /data/parts/part-1-of-4.rpart
              /data/parts/part-2-of-4.rpart /data/parts/part-3-of-4.rpart
              -o /data/monastery.png
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: rayme-data
