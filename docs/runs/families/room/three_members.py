"""Release 0.6: the mean of three switchers (the vision file's own, 0.3's crop switcher and the
room round's crop member). Since 0.7 the shipped switcher is built by recipes/train_switcher.py's
``combine_with`` (docs/runs/families/four_members/release_0_7.yaml); its first three members are these (tested).

    python docs/runs/families/room/three_members.py runs/s18/three/switcher_ensemble.pt

Nothing is trained here. The members come from committed files: the vision file's own switcher
(checkpoints/vision_controller.pt), 0.3's round-2 crop switcher (the crop member of the two-member ensemble
shipped in releases 0.3-0.5: docs/runs/families/crop_switcher/round2/crop_switcher.pt) and the crop member of this
study's run (docs/runs/families/room/switcher_ensemble.pt).
"""
import sys

from pamc_torchrl.modules.switchers import EnsembleSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher, load_vision_system, save_switcher

VISION = "checkpoints/vision_controller.pt"
_, own, _ = load_vision_system(VISION, head="own")
shipped_crop, _ = load_switcher("docs/runs/families/crop_switcher/round2/crop_switcher.pt", vision_checkpoint=VISION)
room, _ = load_switcher("docs/runs/families/room/switcher_ensemble.pt", vision_checkpoint=VISION)
room_crop = room.members[1]
three = EnsembleSwitcher([own, shipped_crop, room_crop], reduce="mean").eval()
save_switcher(sys.argv[1], three, vision_sha256=file_sha256(VISION),
              summary={"what": "mean of the own switcher, the shipped crop member and the room round's crop member "
                               "(docs/runs/families/room/three_members.py)"})
print("wrote", sys.argv[1])
