"""Gymnasium's registration of BalloonCatch-v0: gymnasium.make("BalloonCatch-v0", scene="gusty")."""


def register():
    import gymnasium
    if "BalloonCatch-v0" in gymnasium.registry:
        return
    # No max_episode_steps: the episode's horizon T is the scene's, and reaching it terminates.
    gymnasium.register(id="BalloonCatch-v0", entry_point="balloon_catch.env:BalloonCatchEnv")
