"""Packaging of robot_bridge (ament_python): colcon builds it into lib/robot_bridge/."""

from setuptools import find_packages, setup

PACKAGE = 'robot_bridge'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'PROTOCOL.md']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='Bridge from the graph to a real robot over UDP, and a robot emulator.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'robot_bridge = robot_bridge.node:main',
            'robot_emulator = robot_bridge.emulator:main',
        ],
    },
)
