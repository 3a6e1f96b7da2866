"""
ament_python set-up: executables go to lib/ratmotion_ros, data to share/ratmotion_ros.

``colcon build`` installs the console scripts into lib/ratmotion_ros (setup.cfg), where
``ros2 run`` looks; ``pip install --editable .`` (``make venv``) puts them into the
environment's bin directory.
"""

from glob import glob
import os

from setuptools import find_packages
from setuptools import setup

package_name = 'ratmotion_ros'


def _tree(folder):
    """List data_files entries for every file below ``folder`` (bags are directories)."""
    entries = []
    for root, _, files in os.walk(folder):
        if files:
            entries.append((os.path.join('share', package_name, root),
                            [os.path.join(root, name) for name in sorted(files)]))
    return entries


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'benchmarks']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/launch', sorted(glob('launch/*.launch.*'))),
    ] + _tree('bags'),
    install_requires=['setuptools'],
    # Compiled kernels are cached next to their sources (numba), so the package stays unzipped.
    zip_safe=False,
    maintainer='ratmotion_ros developers',
    maintainer_email='ratmotion@example.com',
    description='G2 rational spline motions of degree 6 through rigid-body keyframes.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ratmotion_node = ratmotion_ros.node:main',
            'ratmotion_bag = ratmotion_ros.bag_tool.cli:main',
            'ratmotion_report = ratmotion_ros.tools.report:main',
        ],
    },
)
