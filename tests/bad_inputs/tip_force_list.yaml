name: tip_force_list
description: A static law named by a list
tip_force: [a]
parameters: {E_sample: 1 GPa}
