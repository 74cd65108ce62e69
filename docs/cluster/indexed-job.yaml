# One mcrender render split over a Kubernetes Indexed Job: pod i (its
# JOB_COMPLETION_INDEX) renders samples [i·SPP/TASKS, (i+1)·SPP/TASKS) of every
# pixel into /work/part-i.state; merge-job.yaml then merges the parts into
# one image, bit for bit the single render of SPP spp. See docs/cluster.md.
#
#   kubectl apply -f docs/cluster/indexed-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/mcrender-parts
#   kubectl apply -f docs/cluster/merge-job.yaml
#
# /work is a ReadWriteMany volume holding the scene (and its meshes); the
# image runs `mcrender` from its PATH. SPP and TASKS must equal
# `completions` here and in the merge Job.
apiVersion: batch/v1
kind: Job
metadata:
  name: mcrender-parts
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  # A failed or evicted pod is retried; it resumes from its last checkpoint.
  backoffLimit: 48
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: render
          image: registry.example.com/mcrender:latest
          env:
            - name: SPP
              value: "4096"
            - name: TASKS
              value: "16"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              i=$JOB_COMPLETION_INDEX
              start=$((i * SPP / TASKS))
              end=$(((i + 1) * SPP / TASKS))
              part=/work/part-$i.state
              resume=""
              if [ -f "$part" ]; then resume="--resume $part"; fi
              exec mcrender render /work/scene.xml --seed 0 \
                --spp-range "$start..$end" \
                --checkpoint "$part" --checkpoint-every 300 $resume \
                -o "/work/part-$i.exr"
          resources:
            requests:
              cpu: "16"
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: mcrender-work
