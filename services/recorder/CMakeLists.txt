# Recorder service: core (its configuration; no DDS) and node (discovery-driven subscriptions);
# the bag storage it writes with is common/bag.
add_subdirectory(core)
add_subdirectory(node)
