"""Study only (not shipped): the shipped mean of four without 0.6's room member.

    python docs/runs/families/four_members/without_room.py runs/s19/b.pt

Members: the vision file's own switcher, 0.3's crop switcher and 0.7's crop switcher (members 0, 1 and
3 of checkpoints/switcher_ensemble.pt). Nothing is trained here.
"""
import sys

from pamc_torchrl.modules.switchers import EnsembleSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher, save_switcher

VISION = "checkpoints/vision_controller.pt"
four, _ = load_switcher("checkpoints/switcher_ensemble.pt", vision_checkpoint=VISION)
own, crop_0_3, _, crop_0_7 = four.members
save_switcher(sys.argv[1], EnsembleSwitcher([own, crop_0_3, crop_0_7], reduce="mean").eval(),
              vision_sha256=file_sha256(VISION),
              summary={"what": "study: the shipped mean of four without the room member "
                               "(docs/runs/families/four_members/without_room.py)"})
print("wrote", sys.argv[1])
