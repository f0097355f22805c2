"""Packaging of soccer_rosbag2 (ament_python): colcon builds it into lib/soccer_rosbag2/."""

from setuptools import find_packages, setup

PACKAGE = 'soccer_rosbag2'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='rosbag2 MCAP bags: reader, writer, recorder, player and the ros2 bag verbs.',
    license='Apache-2.0',
    entry_points={
        'soccer_ros2cli.command': [
            'bag = soccer_rosbag2.command',
        ],
    },
)
