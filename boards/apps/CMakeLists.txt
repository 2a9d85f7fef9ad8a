# Board applications: the Lie demo (main job until the control task lands).
