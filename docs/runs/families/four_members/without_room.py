"""Study only (not shipped): the shipped mean of four without session 18's room member.

    python docs/runs/families/four_members/without_room.py runs/s19/b.pt

Members: the vision file's own switcher, session 12's crop switcher and session 19's crop switcher (members 0, 1 and
3 of checkpoints/switcher_ensemble.pt). Nothing is trained here.
"""
import sys

from pamc_torchrl.modules.switchers import EnsembleSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher, save_switcher

VISION = "checkpoints/vision_controller.pt"
four, _ = load_switcher("checkpoints/switcher_ensemble.pt", vision_checkpoint=VISION)
own, session12, _, session19 = four.members
save_switcher(sys.argv[1], EnsembleSwitcher([own, session12, session19], reduce="mean").eval(),
              vision_sha256=file_sha256(VISION),
              summary={"what": "study: the shipped mean of four without the room member "
                               "(docs/runs/families/four_members/without_room.py)"})
print("wrote", sys.argv[1])
