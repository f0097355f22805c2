"""Packaging of soccer_ros2cli (ament_python): colcon builds it into lib/soccer_ros2cli/."""

from setuptools import find_packages, setup

PACKAGE = 'soccer_ros2cli'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', ['config/fastdds.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='Soccer agent developers',
    maintainer_email='soccer-agent@example.com',
    description='A subset of the ros2 command for ROS 2 from PyPI wheels.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ros2 = soccer_ros2cli.main:main',
        ],
    },
)
