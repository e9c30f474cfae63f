# DQN trainer and transfer learning (filled in by the DQN work).
