"""The mean of three switchers: the vision file's own, the shipped crop member and the room round's crop member.

    python docs/runs/families/room/three_members.py runs/s18/three/switcher_ensemble.pt

A draft for a closed-loop look (docs/runs/families/room/README.md); nothing is trained here.
"""
import sys

from pamc_torchrl.modules.switcher import EnsembleSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher, save_switcher

VISION = "checkpoints/vision_controller.pt"
shipped, _ = load_switcher("checkpoints/switcher_ensemble.pt", vision_checkpoint=VISION)
room, _ = load_switcher("docs/runs/families/room/switcher_ensemble.pt", vision_checkpoint=VISION)
own, shipped_crop = shipped.members
room_crop = room.members[1]
three = EnsembleSwitcher([own, shipped_crop, room_crop], reduce="mean").eval()
save_switcher(sys.argv[1], three, vision_sha256=file_sha256(VISION),
              summary={"what": "mean of the own switcher, the shipped crop member and the room round's crop member "
                               "(docs/runs/families/room/three_members.py)"})
print("wrote", sys.argv[1])
