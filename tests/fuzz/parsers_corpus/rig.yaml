	# The camera rig of the synthetic scenes (`stemcut synth scene`; synth::DefaultRig()):
# two RealSense D415s 0.4 m apart along the row, 0.2 m in front of the base origin
# and 3 cm above it, each turned 12° about the base y axis towards the middle.
#
# Frames (named target_from_source):
#   base    the harvester base frame of the paper's windows, metres: x along the
#           row (the gantry's stroke), y down, z away from the cameras (depth);
#   camera  each camera's optical frame, metres: x right, y down, z forward;
#   gantry  the controller's frame, mm from the gantry's home corner: x along the
#           stroke, y towards the fruit, z up.
# gantry_mm = 1000 * rotation * base_m + translation_mm puts the paper's
# workspace window (x ±0.3, y ±0.2, z 0.5–0.7 m) over the row of data/sim/scene.yaml:
# base (0, 0, 0.6) m is gantry (231, 150, 196) mm, the middle of that row.
cameras:
  - name: cam1
    base_from_camera:
      rotation: [[0.9781476007338057, 0, 0.20791169081775931], [0, 1, 0], [-0.20791169081775931, 0, 0.9781476007338057]]
      translation_m: [-0.2, -0.03, -0.2]
  - name: cam2
    base_from_camera:
      rotation: [[0.9781476007338057, 0, -0.20791169081775931], [0, 1, 0], [0.20791169081775931, 0, 0.9781476007338057]]
      translation_m: [0.2, -0.03, -0.2]
gantry_from_base:
  rotation: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
  translation_mm: [231, -450, 196]
  scale: 1000
