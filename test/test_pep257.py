# Copyright 2026 ratmotion_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License").

import os

from ament_pep257.main import main
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    paths = [os.path.join(ROOT, name) for name in
             ('ratmotion_ros', 'msg_adapters', 'test', 'benchmarks')]
    rc = main(argv=[p for p in paths if os.path.exists(p)])
    assert rc == 0, 'Found code style errors / warnings'
