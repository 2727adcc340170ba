# Issue 7, reproduction 2 (paper Sec. IV-B-1, Fig. experimentCond): three virtual subjects spanning
# the paper's participants (168.3 +- 3.78 cm, 67.67 +- 5.51 kg: mean - 1 SD, mean, mean + 1 SD),
# wearing the exo in zero-torque, pushed from behind in 5 directions to each side (10 to 50
# degrees off forward): 5 recovery steps per side per subject. Each direction is pushed at 600 and
# 700 N; the analysis takes the weakest push after which the person stepped with the leg the
# controller chose (as the paper did not record trials with another recovery strategy).
#   scripts/reproduce.sh zero_torque
name: paper_zero_torque
base: ../scenarios/forward_push_500n_exo_zero_torque_human_steps_recovers.yaml
fixed: {duration_s: 6.0, exo.mode: zero_torque, human.stepping: true, exo.controller: paper}
cases:
  s1: {human.height_m: 1.645, human.mass_kg: 62.16}
  s2: {human.height_m: 1.683, human.mass_kg: 67.67}
  s3: {human.height_m: 1.721, human.mass_kg: 73.18}
parameters:
  push.force_n: [600, 700]
  push.direction_deg: [-50, -40, -30, -20, -10, 10, 20, 30, 40, 50]
