# Recorder service: only its node (discovery-driven subscriptions, config); the bag storage
# it writes with is common/bag.
add_subdirectory(node)
