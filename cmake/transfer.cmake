# beta-decay transfer learning (filled in by the transfer work).
