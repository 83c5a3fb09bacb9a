"""The plants as Gymnasium environments (docs/task.md): ``evohw/BallBeam-v0`` (the ch.9 integer
beam, one ms a step) and ``evohw/MobilePendulum-v0`` (the ch.7 robot, one 10-ms control period
a step). They are registered when ``evohw`` and ``gymnasium`` are both imported
(:data:`evohw.ENVIRONMENTS`); this package needs Gymnasium (the ``peers`` extra)."""
