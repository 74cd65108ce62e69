# The merge step of indexed-job.yaml: apply once job/mcrender-parts is
# complete. The parts may come in any order: merging is exact.
apiVersion: batch/v1
kind: Job
metadata:
  name: mcrender-merge
spec:
  backoffLimit: 4
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: merge
          image: registry.example.com/mcrender:latest
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              exec mcrender merge /work/part-*.state -o /work/render.exr \
                --variance /work/render.variance.exr --state /work/merged.state
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: mcrender-work
