"""rlpipe's environments: finite MDPs and the MuJoCo lunar lander.

Every world is a batched TorchRL ``EnvBase`` and is registered with Gymnasium under
``rlpipe/<Name>-v<k>`` when this package is imported.
"""
