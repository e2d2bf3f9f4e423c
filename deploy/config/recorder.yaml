# svr_recorder: which topics to record and how. Command-line flags override these.
recorder:
  output: out/bags/run          # bag folder to create; must not exist
  all: true                     # every topic on the domain (or list `topics`, or `regex`)
  topics: []
  regex: ""
  exclude_regex: ""
  discovery_period_ms: 200      # how often new topics are looked for
  flush_interval_ms: 100        # one transaction per interval: a crash loses at most this
  queue_capacity_messages: 20000
  queue_capacity_mb: 512
  max_file_mb: 0                # split the bag into files of this size; 0 = never
  max_file_duration_s: 0        # or of this span; 0 = never
