# svr_policy (services/policy) driving with the learned policy (svr/policy/cil_policy.h): the
# cil keys deploy/config/policy.yaml does not reach. Paths are relative to this file.
scenario: ../scenarios/turns.yaml    # the route whose junction commands select the branches
driver: cil
cil:
  model: ../../out/cil/policy.pt     # a trained model and its side file policy.pt.json (--model overrides)
  image_topic: /svr/ar/camera/image  # the AR image; /svr/real/camera/image drives on the real camera alone
  max_image_age_s: 0.25              # about 4 frames of the 15 Hz camera; older: brake
